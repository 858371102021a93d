# office: area and object tags (metres, map frame; theta = the way the object faces)
areas:
- {name: phdRoom, label: phd room, x: 3.0, y: 2.5}
- {name: laboratory, label: lab, x: 12.0, y: 2.5}
- {name: meetingRoom, label: meeting room, x: 20.0, y: 3.0}
- {name: professorOffice, label: professor office, x: 4.0, y: 10.0}
- {name: bathroom, x: 12.5, y: 9.0}
- {name: corridor, x: 10.0, y: 6.0}
objects:
- name: door1
  type: Door
  x: 4.5
  y: 5.0
  theta: 1.5708
  size: [0.9, 0.15, 2.1]
  properties: {color: brown}
- name: door2
  type: Door
  x: 12.5
  y: 5.0
  theta: 1.5708
  size: [0.9, 0.15, 2.1]
  properties: {color: brown}
- name: door3
  type: Door
  x: 20.5
  y: 5.0
  theta: 1.5708
  size: [0.9, 0.15, 2.1]
  properties: {color: brown}
- name: door4
  type: Door
  x: 5.5
  y: 7.0
  theta: -1.5708
  size: [0.9, 0.15, 2.1]
  properties: {color: brown}
- name: door5
  type: Door
  x: 12.5
  y: 7.0
  theta: -1.5708
  size: [0.9, 0.15, 2.1]
  properties: {color: brown}
- name: window1
  type: Window
  x: 0.575
  y: 6.0
  theta: 0.0
  size: [1.2, 0.15, 1.0]
  label: corridor window
  properties: {open: false}
- name: desk1
  type: Desk
  x: 1.6
  y: 1.3
  theta: 1.5708
  size: [1.6, 0.8, 0.75]
  properties: {color: white}
- name: desk2
  type: Desk
  x: 4.2
  y: 1.3
  theta: 1.5708
  size: [1.6, 0.8, 0.75]
  properties: {color: white}
- name: desk3
  type: Desk
  x: 7.4
  y: 3.0
  theta: 3.1416
  size: [1.6, 0.8, 0.75]
  properties: {color: grey}
- name: desk4
  type: Desk
  x: 10.4
  y: 1.3
  theta: 1.5708
  size: [1.6, 0.8, 0.75]
- name: cabinet1
  type: Cabinet
  x: 15.8
  y: 2.0
  theta: 3.1416
  size: [1.0, 0.5, 1.9]
  properties: {material: metal}
- name: table1
  type: Table
  x: 20.5
  y: 2.2
  theta: 1.5708
  size: [2.4, 1.2, 0.75]
  label: meeting table
- name: desk5
  type: Desk
  x: 3.0
  y: 11.4
  theta: -1.5708
  size: [1.8, 0.9, 0.75]
  properties: {color: brown}
- name: bookshelf1
  type: Bookshelf
  x: 9.9
  y: 10.0
  theta: 3.1416
  size: [1.8, 0.4, 2.0]
- name: sofa1
  type: Sofa
  x: 18.0
  y: 12.0
  theta: -1.5708
  size: [2.0, 0.9, 0.8]
  properties: {color: red}
- name: whiteboard1
  type: Whiteboard
  x: 24.395
  y: 2.8
  theta: 3.1416
  size: [2.0, 0.06, 1.2]
- name: sink1
  type: Sink
  x: 11.2
  y: 12.15
  theta: -1.5708
  size: [0.6, 0.45, 0.85]
- name: toilet1
  type: Toilet
  x: 13.9
  y: 11.9
  theta: 3.1416
  size: [0.4, 0.7, 0.8]
- name: coffeeMachine1
  type: CoffeeMachine
  x: 24.1
  y: 9.0
  theta: 3.1416
  size: [0.4, 0.45, 0.5]
  properties: {color: black, 'on': false}
- name: plant1
  type: Plant
  x: 15.0
  y: 12.0
  theta: 0.0
  size: [0.5, 0.5, 1.2]

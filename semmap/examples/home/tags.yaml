# home: area and object tags (metres, map frame; theta = the way the object faces)
areas:
- {name: livingRoom, label: living room, x: 4.0, y: 3.5}
- {name: kitchen, x: 10.5, y: 4.5}
objects:
- name: door1
  type: Door
  x: 8.0
  y: 4.5
  theta: 3.1416
  size: [0.9, 0.15, 2.1]
  label: kitchen door
  properties: {color: white}
- name: frontDoor1
  type: Door
  x: 3.0
  y: 0.5
  theta: 1.5708
  size: [0.9, 0.15, 2.1]
  label: front door
  properties: {color: brown}
- name: sofa1
  type: Sofa
  x: 4.0
  y: 7.6
  theta: -1.5708
  size: [2.2, 0.9, 0.8]
  properties: {color: grey}
- name: armchair1
  type: Armchair
  x: 2.2
  y: 4.2
  theta: 0.0
  size: [0.8, 0.8, 0.9]
  properties: {color: green}
- name: armchair2
  type: Armchair
  x: 2.2
  y: 2.6
  theta: 0.0
  size: [0.8, 0.8, 0.9]
  properties: {color: green}
- name: coffeeTable1
  type: CoffeeTable
  x: 4.0
  y: 5.8
  theta: 0.0
  size: [1.2, 0.6, 0.45]
- name: tv1
  type: Television
  x: 7.8
  y: 2.4
  theta: 3.1416
  size: [1.2, 0.1, 0.7]
  label: tv
  properties: {'on': false}
- name: tvStand1
  type: Cabinet
  x: 7.6
  y: 2.4
  theta: 3.1416
  size: [1.4, 0.45, 0.5]
  label: tv stand
- name: bookshelf1
  type: Bookshelf
  x: 6.4
  y: 8.225
  theta: -1.5708
  size: [1.6, 0.35, 2.0]
- name: window1
  type: Window
  x: 0.575
  y: 2.5
  theta: 0.0
  size: [1.4, 0.15, 1.2]
  properties: {open: false}
- name: window2
  type: Window
  x: 5.5
  y: 0.575
  theta: 1.5708
  size: [1.4, 0.15, 1.2]
  properties: {open: true}
- name: lamp1
  type: Lamp
  x: 1.1
  y: 7.8
  theta: 0.0
  size: [0.4, 0.4, 1.6]
  label: floor lamp
- name: lamp2
  type: Lamp
  x: 6.9
  y: 7.7
  theta: 0.0
  size: [0.3, 0.3, 0.5]
  label: table lamp
- name: plant1
  type: Plant
  x: 7.5
  y: 7.9
  theta: 0.0
  size: [0.5, 0.5, 1.0]
- name: plant2
  type: Plant
  x: 1.1
  y: 1.1
  theta: 0.0
  size: [0.4, 0.4, 0.8]
- name: painting1
  type: Painting
  x: 4.0
  y: 8.395
  theta: -1.5708
  size: [1.0, 0.04, 0.7]
- name: rug1
  type: Rug
  x: 4.0
  y: 4.6
  theta: 0.0
  size: [2.0, 1.4, 0.01]
- name: diningTable1
  type: DiningTable
  x: 5.2
  y: 3.0
  theta: 0.0
  size: [1.6, 0.9, 0.75]
  label: dining table
- name: chair1
  type: Chair
  x: 4.666
  y: 3.764
  theta: -1.5708
  size: [0.45, 0.45, 0.9]
  properties: {color: brown}
- name: chair2
  type: Chair
  x: 5.709
  y: 3.777
  theta: -1.5708
  size: [0.45, 0.45, 0.9]
  properties: {color: brown}
- name: chair3
  type: Chair
  x: 4.658
  y: 2.21
  theta: 1.5708
  size: [0.45, 0.45, 0.9]
  properties: {color: brown}
- name: chair4
  type: Chair
  x: 5.739
  y: 2.196
  theta: 1.5708
  size: [0.45, 0.45, 0.9]
  properties: {color: brown}
- name: fridge1
  type: Fridge
  x: 12.075
  y: 7.7
  theta: 3.1416
  size: [0.7, 0.7, 1.8]
  label: fridge
- name: oven1
  type: Oven
  x: 9.2
  y: 8.125
  theta: -1.5708
  size: [0.6, 0.6, 0.9]
- name: sink1
  type: Sink
  x: 10.0
  y: 8.125
  theta: -1.5708
  size: [0.8, 0.6, 0.9]
- name: dishwasher1
  type: Dishwasher
  x: 10.8
  y: 8.125
  theta: -1.5708
  size: [0.6, 0.6, 0.85]
- name: counter1
  type: Counter
  x: 11.9
  y: 3.5
  theta: 3.1416
  size: [3.0, 0.6, 0.9]
  label: kitchen counter
- name: microwave1
  type: Microwave
  x: 11.9
  y: 2.8
  theta: 3.1416
  size: [0.5, 0.4, 0.3]
- name: kettle1
  type: Kettle
  x: 11.9
  y: 3.6
  theta: 3.1416
  size: [0.2, 0.2, 0.25]
- name: kitchenTable1
  type: Table
  x: 10.0
  y: 2.6
  theta: 0.0
  size: [1.2, 0.8, 0.75]
  label: kitchen table
- name: stool1
  type: Stool
  x: 9.2
  y: 2.6
  theta: 0.0
  size: [0.35, 0.35, 0.65]
- name: stool2
  type: Stool
  x: 10.8
  y: 2.6
  theta: 3.1416
  size: [0.35, 0.35, 0.65]
- name: cupboard1
  type: Cupboard
  x: 8.6
  y: 1.1
  theta: 1.5708
  size: [0.8, 0.5, 2.0]
- name: trashBin1
  type: TrashBin
  x: 11.9
  y: 1.0
  theta: 3.1416
  size: [0.35, 0.35, 0.6]
- name: window3
  type: Window
  x: 10.3
  y: 0.575
  theta: 1.5708
  size: [1.2, 0.15, 1.0]
  properties: {open: false}
- name: clock1
  type: Clock
  x: 8.095
  y: 6.5
  theta: 0.0
  size: [0.3, 0.04, 0.3]
- name: radiator1
  type: Radiator
  x: 11.0
  y: 0.675
  theta: 1.5708
  size: [1.0, 0.1, 0.6]
- name: remote1
  type: RemoteControl
  x: 4.2
  y: 5.8
  theta: 0.0
  size: [0.05, 0.18, 0.02]
  label: remote
- name: vase1
  type: Vase
  x: 3.6
  y: 5.8
  theta: 0.0
  size: [0.15, 0.15, 0.3]
  properties: {color: blue}
- name: cushion1
  type: Cushion
  x: 4.6
  y: 7.55
  theta: -1.5708
  size: [0.45, 0.15, 0.45]
  properties: {color: yellow}

# home: objects present in the building but not yet in the map (same format as tags)
objects:
- name: fireplace1
  type: Fireplace
  x: 0.875
  y: 6.0
  theta: 0.0
  size: [1.5, 0.6, 1.1]
  properties: {material: stone}
- name: book1
  type: Book
  x: 6.4
  y: 8.225
  theta: -1.5708
  size: [0.15, 0.22, 0.03]
  properties: {color: red}
- name: mug1
  type: Mug
  x: 10.0
  y: 2.6
  theta: 0.0
  size: [0.08, 0.08, 0.1]
  properties: {color: white}
- name: laptop1
  type: Laptop
  x: 5.2
  y: 3.0
  theta: 0.0
  size: [0.35, 0.25, 0.02]
- name: slippers1
  type: Slippers
  x: 1.3
  y: 5.0
  theta: 0.0
  size: [0.3, 0.3, 0.1]

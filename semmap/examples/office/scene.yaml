# office: objects present in the building but not yet in the map (same format as tags)
objects:
- name: printer1
  type: Printer
  x: 15.9
  y: 4.2
  theta: 3.1416
  size: [0.6, 0.5, 0.5]
  properties: {color: white}
- name: emergencyDoor1
  type: EmergencyDoor
  x: 24.5
  y: 10.5
  theta: 3.1416
  size: [1.2, 0.15, 2.1]
  properties: {color: green}
- name: fireExtinguisher1
  type: FireExtinguisher
  x: 16.5
  y: 6.8
  theta: -1.5708
  size: [0.2, 0.2, 0.6]
  properties: {color: red}
- name: trashBin1
  type: TrashBin
  x: 8.0
  y: 0.9
  theta: 1.5708
  size: [0.35, 0.35, 0.5]

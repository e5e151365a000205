# j2 and j3 are parallel (alpha 0 on the DH row of j2): the DH common normal is undefined there
kincal_model: 1
name: parallel-dh
units: {length: mm, angle: deg}
joints:
  - {name: j1, type: revolute, lower: -180, upper: 180}
  - {name: j2, type: revolute, lower: -90, upper: 110}
  - {name: j3, type: revolute, lower: -230, upper: 50}
chain:
  - row: base
    transforms: [{tx: 0}, {ty: 0}, {tz: 0}, {rx: 0}, {ry: 0}, {rz: 0}]
  - dh: {joint: j1, theta: 0, d: 352, a: 70, alpha: -90}
  - dh: {joint: j2, theta: -90, d: 0, a: 360, alpha: 0}
  - dh: {joint: j3, theta: 0, d: 0, a: 0, alpha: -90}
  - row: tool
    transforms: [{tx: 0}, {ty: 0}, {tz: 65}]

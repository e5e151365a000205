kincal_model: 1
name: two-axis
units: {length: mm, angle: deg}
joints:
  - {name: j1, type: revolute, lower: -180, upper: 180}
  - {name: j2, type: rotary, lower: -90, upper: 110}
chain:
  - row: base
    transforms: [{tx: 0}, {ty: 0}, {tz: 0}, {rx: 0}, {ry: 0}, {rz: 0}]
  - dh: {joint: j1, theta: 0, d: 352, a: 70, alpha: -90}
  - hayati: {joint: j2, theta: -90, a: 360, alpha: 0, beta: 0}
  - row: tool
    transforms: [{tx: 0}, {ty: 0}, {tz: 65, fixed: true}]
fixed: [base.rz]

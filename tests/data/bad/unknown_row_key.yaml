# expected: 8: unknown key 'offset' in dh row 'j1'; expected joint, name, theta, d, a, alpha, fixed, sign or prior_sigma
kincal_model: 1
units: {length: mm, angle: deg}
joints:
  - {name: j1, type: revolute}
chain:
  - dh: {joint: j1, theta: 0, d: 352, a: 70,
         offset: 5, alpha: -90}

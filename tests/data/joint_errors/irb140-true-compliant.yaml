# kincal robot model: lengths in mm, angles in deg.
kincal_model: 1
name: irb140-true
description: "simulated true robot: irb140 with random errors (seed 9)"
units: {length: mm, angle: deg}
joints:
  - {name: j1, type: revolute, lower: -180, upper: 180}
  - {name: j2, type: revolute, lower: -90, upper: 110}
  - {name: j3, type: revolute, lower: -230, upper: 50}
  - {name: j4, type: revolute, lower: -200, upper: 200}
  - {name: j5, type: revolute, lower: -115, upper: 115}
  - {name: j6, type: revolute, lower: -400, upper: 400}
chain:
  - row: base
    transforms:
      - {tx: -0.9948331206285728}
      - {ty: -0.4970212551682851}
      - {tz: -0.735075499774209}
      - {rx: 0.013332408489972993}
      - {ry: 0.02409774647070726}
      - {rz: 0.014003587606983737}
  - dh: {joint: j1, theta: 0.010477989185107605, d: 352.0079867716224, a: 69.29888279580894, alpha: -90.00264607734924}
  - hayati: {joint: j2, theta: -89.98555700303108, a: 360.9783508899797, alpha: -0.018817943573854846, beta: 0.014925866242167348}
  - dh: {joint: j3, theta: 0.024783584129008617, d: 0.8955951596848142, a: -0.8973222819014075, alpha: -90.00413768370221}
  - dh: {joint: j4, theta: 0.02364640523171671, d: 380.6800328712951, a: 0.45274706361797334, alpha: 90.00116198760037}
  - dh: {joint: j5, theta: -0.018070517361461796, d: -0.35645550208929566, a: -0.5383619244487496, alpha: -89.97841288814959}
  - row: j6
    transforms:
      - {rz: -0.014496286592343175, joint: j6}
  - row: tool
    transforms:
      - {tx: 49.250271295100845}
      - {ty: 0.6946697451757902}
      - {tz: 119.57533503919964}
joint_errors:  # q_j + sum of value * b(q) / scale over the joint's terms
  gravity: [0, 0, -9.80665]  # m/s^2, robot base frame
  masses:  # kg; com in mm, in the frame after the transform named by after
    - {link: j1_body, after: j1.theta, mass: 16.109723659445436, com: [220.55657366545336, -287.71456140775604, -283.65249080170037]}
    - {link: j2_body, after: j2.theta, mass: 15.77003714781151, com: [-147.7701878121652, 56.649582947259034, -155.14203979451798]}
    - {link: j3_body, after: j3.theta, mass: 14.231545320193854, com: [-214.9195766485518, 49.52434519205701, -145.39058777160903]}
    - {link: j4_body, after: j4.theta, mass: 4.57245167194508, com: [-115.41328072281868, -101.21839652977545, 136.71758324194923]}
    - {link: j5_body, after: j5.theta, mass: 24.30815548392608, com: [-278.5051385619001, -153.2156544146702, 146.4753873212424]}
    - {link: j6_body, after: j6.theta, mass: 26.073907398531833, com: [209.4075505408153, -160.40880033725264, -132.94189310644907]}
  terms:
    - {name: j2.g, joint: j2, family: known-masses, scale: 522.5432150091927, value: 0.0867498256184311, prior_sigma: 0.05729577951308232}
    - {name: j3.g, joint: j3, family: known-masses, scale: 329.0067600991691, value: 0.09161098226347915, prior_sigma: 0.05729577951308232}
    - {name: j4.g, joint: j4, family: known-masses, scale: 161.33344833432187, value: 0.08218178845946111, prior_sigma: 0.05729577951308232}
    - {name: j5.g, joint: j5, family: known-masses, scale: 147.9797956540231, value: 0.11367934503040285, prior_sigma: 0.05729577951308232}
    - {name: j6.g, joint: j6, family: known-masses, scale: 66.99818605935883, value: 0.06406272829010319, prior_sigma: 0.05729577951308232}
    - {name: j1.h1s, joint: j1, family: harmonic, order: 1, function: sin, scale: 0.9999420852195524, value: -0.003880733476197891, prior_sigma: 0.011459155902616465}
    - {name: j1.h1c, joint: j1, family: harmonic, order: 1, function: cos, scale: 0.9999992494576042, value: -0.004287335021821848, prior_sigma: 0.011459155902616465}
    - {name: j1.h2s, joint: j1, family: harmonic, order: 2, function: sin, scale: 0.9999968226632547, value: 0.008066856904962871, prior_sigma: 0.011459155902616465}
    - {name: j1.h2c, joint: j1, family: harmonic, order: 2, function: cos, scale: 0.9999969978315434, value: 0.011411935571098309, prior_sigma: 0.011459155902616465}
    - {name: j2.h1s, joint: j2, family: harmonic, order: 1, function: sin, scale: 0.9999819140603965, value: 0.009964532723291852, prior_sigma: 0.011459155902616465}
    - {name: j2.h1c, joint: j2, family: harmonic, order: 1, function: cos, scale: 0.999977637728921, value: 0.006463019626643863, prior_sigma: 0.011459155902616465}
    - {name: j2.h2s, joint: j2, family: harmonic, order: 2, function: sin, scale: 0.9999999397246881, value: 0.006449590278602967, prior_sigma: 0.011459155902616465}
    - {name: j2.h2c, joint: j2, family: harmonic, order: 2, function: cos, scale: 0.9999276568957882, value: -0.00539570297097026, prior_sigma: 0.011459155902616465}
    - {name: j3.h1s, joint: j3, family: harmonic, order: 1, function: sin, scale: 0.9999991812534273, value: 0.0002900167941965137, prior_sigma: 0.011459155902616465}
    - {name: j3.h1c, joint: j3, family: harmonic, order: 1, function: cos, scale: 0.9999876418378052, value: -0.005520161524919788, prior_sigma: 0.011459155902616465}
    - {name: j3.h2s, joint: j3, family: harmonic, order: 2, function: sin, scale: 0.999970442393421, value: -0.008467667393074524, prior_sigma: 0.011459155902616465}
    - {name: j3.h2c, joint: j3, family: harmonic, order: 2, function: cos, scale: 0.9999967250150502, value: -0.007022814814288257, prior_sigma: 0.011459155902616465}
    - {name: j4.h1s, joint: j4, family: harmonic, order: 1, function: sin, scale: 0.9999998293363774, value: 0.007761974947754645, prior_sigma: 0.011459155902616465}
    - {name: j4.h1c, joint: j4, family: harmonic, order: 1, function: cos, scale: 0.9999766144688198, value: -0.004148308988259, prior_sigma: 0.011459155902616465}
    - {name: j4.h2s, joint: j4, family: harmonic, order: 2, function: sin, scale: 0.999974835782428, value: -0.00041776459478981044, prior_sigma: 0.011459155902616465}
    - {name: j4.h2c, joint: j4, family: harmonic, order: 2, function: cos, scale: 0.9999993173455679, value: 0.000333380813599188, prior_sigma: 0.011459155902616465}
    - {name: j5.h1s, joint: j5, family: harmonic, order: 1, function: sin, scale: 0.9999991810754711, value: 0.009539331829523674, prior_sigma: 0.011459155902616465}
    - {name: j5.h1c, joint: j5, family: harmonic, order: 1, function: cos, scale: 0.9999993576990224, value: -0.004632229178407901, prior_sigma: 0.011459155902616465}
    - {name: j5.h2s, joint: j5, family: harmonic, order: 2, function: sin, scale: 0.9999988730275403, value: -0.011272556722077389, prior_sigma: 0.011459155902616465}
    - {name: j5.h2c, joint: j5, family: harmonic, order: 2, function: cos, scale: 0.9999974307969144, value: 0.005032807842557694, prior_sigma: 0.011459155902616465}
    - {name: j6.h1s, joint: j6, family: harmonic, order: 1, function: sin, scale: 0.9999928562182685, value: -0.008707176697432996, prior_sigma: 0.011459155902616465}
    - {name: j6.h1c, joint: j6, family: harmonic, order: 1, function: cos, scale: 0.9998829430555063, value: 0.009693547462542149, prior_sigma: 0.011459155902616465}
    - {name: j6.h2s, joint: j6, family: harmonic, order: 2, function: sin, scale: 0.9999098499345943, value: -0.004380469420104949, prior_sigma: 0.011459155902616465}
    - {name: j6.h2c, joint: j6, family: harmonic, order: 2, function: cos, scale: 0.9999714249751412, value: 0.005000468076407174, prior_sigma: 0.011459155902616465}

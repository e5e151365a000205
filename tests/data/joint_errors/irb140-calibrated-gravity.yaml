# kincal robot model: lengths in mm, angles in deg.
kincal_model: 1
name: irb140-paper-calibrated
description: "calibrated from sim.csv (50 measurements); ABB IRB 140 as in Table 1 of the COBEM 2019 paper (Hayati on the theta3 row)"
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
      - {tx: 0.36500189083230994}
      - {ty: 0.28673914376950327}
      - {tz: -0.1277292436767286}
      - {rx: 0.002395408274240218}
      - {ry: -0.003790765042404157}
      - {rz: 0}
  - dh: {joint: j1, theta: -0.022238004309881095, d: 352, a: 70.88370638253397, alpha: -90.01721781714392}
  - dh: {joint: j2, theta: -89.97514937595261, d: 0.4288761162983762, a: 360.2845478867642, alpha: 0.015475546587023145}
  - hayati: {joint: j3, theta: 0, a: -0.7476702057477207, alpha: -90.03146677440837, beta: -0.036177831864778444}
  - dh: {joint: j4, theta: 0.013005250954715239, d: 380.41794303039535, a: 0.1992605296143989, alpha: 90.00870479090405}
  - dh: {joint: j5, theta: 0.0029396338494760443, d: -0.8612404012304111, a: 0.8348507208613558, alpha: -90.00292808049463}
  - row: j6
    transforms:
      - {rz: 0, joint: j6}
  - row: tool
    transforms:
      - {tx: 0.8162340290730279}
      - {ty: -0.6447126883829232}
      - {tz: 64.9393759519463}
joint_errors:  # q_j + sum of value * b(q) / scale over the joint's terms
  gravity: [0, 0, -9.80665]  # m/s^2, robot base frame
  terms:
    - {name: j2.g.j2.mcx, joint: j2, family: gravity, body: j2, moment: mcx, scale: 9.806472637520386, value: 0.06750288228516144, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j2.mcy, joint: j2, family: gravity, body: j2, moment: mcy, scale: 9.806430701034323, value: -0.001776749242195862, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j3.mcx, joint: j2, family: gravity, body: j3, moment: mcx, scale: 9.80664612628981, value: -0.000569863554501979, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j3.mcy, joint: j2, family: gravity, body: j3, moment: mcy, scale: 9.80643040254463, value: 0.028299680064474444, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j4.mcx, joint: j2, family: gravity, body: j4, moment: mcx, scale: 9.778297611302355, value: -0.004084182660452882, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j4.mcy, joint: j2, family: gravity, body: j4, moment: mcy, scale: 9.806382893213675, value: 0.013330742145359483, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j5.mcx, joint: j2, family: gravity, body: j5, moment: mcx, scale: 9.802633776778139, value: 0.013910829537360218, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j5.mcy, joint: j2, family: gravity, body: j5, moment: mcy, scale: 9.780410849912519, value: -0.00021593516545737368, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j6.mcx, joint: j2, family: gravity, body: j6, moment: mcx, scale: 9.750809119245732, value: -0.001011300731903987, prior_sigma: 0.05729577951308232}
    - {name: j2.g.j6.mcy, joint: j2, family: gravity, body: j6, moment: mcy, scale: 9.765578369223402, value: 0.0003165602893566859, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j3.mcx, joint: j3, family: gravity, body: j3, moment: mcx, scale: 9.80664612628981, value: -0.0019775884679949646, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j3.mcy, joint: j3, family: gravity, body: j3, moment: mcy, scale: 9.80643040254463, value: 0.06158603707992021, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j4.mcx, joint: j3, family: gravity, body: j4, moment: mcx, scale: 9.778297611302355, value: -0.005110873494209346, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j5.mcx, joint: j3, family: gravity, body: j5, moment: mcx, scale: 9.802633776778139, value: 0.027150525436266986, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j5.mcy, joint: j3, family: gravity, body: j5, moment: mcy, scale: 9.780410849912519, value: -0.007265508583191147, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j5.mcz, joint: j3, family: gravity, body: j5, moment: mcz, scale: 9.806382893213675, value: -0.02657253794614569, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j6.mcx, joint: j3, family: gravity, body: j6, moment: mcx, scale: 9.750809119245732, value: -0.0036549614753732295, prior_sigma: 0.05729577951308232}
    - {name: j3.g.j6.mcy, joint: j3, family: gravity, body: j6, moment: mcy, scale: 9.765578369223402, value: 0.001771259539297391, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j4.mcx, joint: j4, family: gravity, body: j4, moment: mcx, scale: 9.76325487000983, value: -0.024256810642455152, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j4.mcy, joint: j4, family: gravity, body: j4, moment: mcy, scale: 9.759036549662554, value: 0.04086838342761332, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j5.mcx, joint: j4, family: gravity, body: j5, moment: mcx, scale: 9.602743859426678, value: 0.038648434881777924, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j5.mcy, joint: j4, family: gravity, body: j5, moment: mcy, scale: 9.727364635373133, value: -0.017753351715960042, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j6.mcx, joint: j4, family: gravity, body: j6, moment: mcx, scale: 9.747936604492558, value: 0.0024536384505213153, prior_sigma: 0.05729577951308232}
    - {name: j4.g.j6.mcy, joint: j4, family: gravity, body: j6, moment: mcy, scale: 9.395688840459284, value: 0.035994133438697035, prior_sigma: 0.05729577951308232}
    - {name: j5.g.j5.mcx, joint: j5, family: gravity, body: j5, moment: mcx, scale: 9.76334909607445, value: 0.09081813853915312, prior_sigma: 0.05729577951308232}
    - {name: j5.g.j5.mcy, joint: j5, family: gravity, body: j5, moment: mcy, scale: 9.803604583220983, value: -0.010044737491529274, prior_sigma: 0.05729577951308232}
    - {name: j5.g.j6.mcx, joint: j5, family: gravity, body: j6, moment: mcx, scale: 9.41862093166991, value: -0.009783287501992184, prior_sigma: 0.05729577951308232}
    - {name: j5.g.j6.mcy, joint: j5, family: gravity, body: j6, moment: mcy, scale: 9.762001256391889, value: 0.0010490772017367422, prior_sigma: 0.05729577951308232}
    - {name: j6.g.j6.mcx, joint: j6, family: gravity, body: j6, moment: mcx, scale: 9.79171685663703, value: -0.006973393173121788, prior_sigma: 0.05729577951308232}
    - {name: j6.g.j6.mcy, joint: j6, family: gravity, body: j6, moment: mcy, scale: 9.742843016486972, value: 0.006810524930445338, prior_sigma: 0.05729577951308232}

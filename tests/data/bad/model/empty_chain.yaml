kincal_model: 1
name: empty-chain
units: {length: mm, angle: deg}
joints: []
chain: []

kincal_model: 1
units: {length: mm, angle: deg}
joints:
	- {name: j1, type: revolute}
chain: []

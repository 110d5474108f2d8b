kind: demonstration
description: 'a spur gear slid down its shaft, parts as CAD exports them (involute teeth as facets) (STEP)'
states:
- {scene: gear_waiting_step.yaml}
- {scene: gear_on_shaft_step.yaml, note: 'the gear on its shaft, on the base plate'}

kind: demonstration
description: 'a spur gear slid down its shaft into mesh with its pinion, parts as CAD exports them (involute teeth as facets) (STEP)'
states:
- {scene: gear_pair_waiting_step.yaml}
- {scene: gear_pair_meshed_step.yaml, note: 'the gear on its shaft, on the plate, its teeth in the pinion''s gaps'}

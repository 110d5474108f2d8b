kind: demonstration
description: 'a spur gear slid down its shaft into mesh with its pinion, parts as CAD exports them (involute teeth as facets)'
states:
- {scene: gear_pair_waiting.yaml}
- {scene: gear_pair_meshed.yaml, note: 'the gear on its shaft, on the plate, its teeth in the pinion''s gaps'}

kind: demonstration
description: 'a spur gear slid down its shaft, parts as CAD exports them (involute teeth as facets)'
states:
- {scene: gear_waiting.yaml}
- {scene: gear_on_shaft.yaml, note: 'the gear on its shaft, on the base plate'}

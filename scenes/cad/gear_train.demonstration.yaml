kind: demonstration
description: 'a gear train built: the pinion slid onto its shaft, then the gear onto the other and into mesh with it'
states:
- {scene: gear_train_parts.yaml}
- {scene: gear_train_pinion_on.yaml, note: 'the pinion on its shaft'}
- {scene: gear_train_meshed.yaml, note: 'the gear in mesh with the pinion'}

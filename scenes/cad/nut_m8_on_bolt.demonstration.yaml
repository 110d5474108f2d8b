kind: demonstration
description: 'an M8 nut screwed onto its bolt, parts as CAD exports them'
states:
- {scene: nut_m8_waiting.yaml}
- {scene: nut_m8_on_bolt.yaml, note: 'the nut screwed down onto the head'}

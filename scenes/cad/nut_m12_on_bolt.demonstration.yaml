kind: demonstration
description: 'an M12 nut screwed onto its bolt, parts as CAD exports them'
states:
- {scene: nut_m12_waiting.yaml}
- {scene: nut_m12_on_bolt.yaml, note: 'the nut screwed down onto the head'}

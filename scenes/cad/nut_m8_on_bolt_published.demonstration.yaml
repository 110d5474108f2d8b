kind: demonstration
description: 'an M8 nut screwed onto its bolt, parts as CAD exports them (published OBJ: split seams, T-junctions)'
states:
- {scene: nut_m8_waiting_published.yaml}
- {scene: nut_m8_on_bolt_published.yaml, note: 'the nut screwed down onto the head'}

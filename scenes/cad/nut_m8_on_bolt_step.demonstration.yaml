kind: demonstration
description: 'an M8 nut screwed onto its bolt, parts as CAD exports them (STEP)'
states:
- {scene: nut_m8_waiting_step.yaml}
- {scene: nut_m8_on_bolt_step.yaml, note: 'the nut screwed down onto the head'}

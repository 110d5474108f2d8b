kind: demonstration
description: 'an M12 nut screwed onto its bolt, parts as CAD exports them (STEP)'
states:
- {scene: nut_m12_waiting_step.yaml}
- {scene: nut_m12_on_bolt_step.yaml, note: 'the nut screwed down onto the head'}

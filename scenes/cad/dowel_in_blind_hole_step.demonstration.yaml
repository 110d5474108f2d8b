kind: demonstration
description: 'a dowel pin into a blind hole, parts as CAD exports them (STEP)'
states:
- {scene: dowel_waiting_step.yaml}
- {scene: dowel_in_blind_hole_step.yaml, note: 'the dowel at the bottom of its hole'}

kind: demonstration
description: 'a dowel pin into a blind hole, parts as CAD exports them'
states:
- {scene: dowel_waiting.yaml}
- {scene: dowel_in_blind_hole.yaml, note: 'the dowel at the bottom of its hole'}

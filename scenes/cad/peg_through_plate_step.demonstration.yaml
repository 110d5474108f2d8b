kind: demonstration
description: 'a 16 mm peg through a clearance bore in a plate onto the table, parts as CAD exports them (STEP)'
states:
- {scene: peg_waiting_step.yaml}
- {scene: peg_through_plate_step.yaml, note: 'the peg through the bore onto the table'}

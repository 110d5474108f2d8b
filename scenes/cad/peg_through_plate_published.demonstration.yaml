kind: demonstration
description: 'a 16 mm peg through a clearance bore in a plate onto the table, parts as CAD exports them (published OBJ)'
states:
- {scene: peg_waiting_published.yaml}
- {scene: peg_through_plate_published.yaml, note: 'the peg through the bore onto the table'}

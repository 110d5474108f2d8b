kind: demonstration
description: 'a lid closed on its box: leaning back on its stop, swung 100 degrees down about its hinge pin, in place'
states:
- {scene: lid_open.yaml}
- {scene: lid_closed.yaml, note: 'the lid closed on the box'}

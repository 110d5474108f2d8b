kind: demonstration
description: a keyed shaft put into a hub's blind bore (the tutorial's step 5)
states:
- {scene: shaft_waiting.yaml}
- {scene: shaft_in_hub.yaml}

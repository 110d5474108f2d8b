kind: demonstration
description: 'a cap locked on its cup: its pins pushed down the bayonet slots, twisted 30 degrees along them'
states:
- {scene: cap_waiting.yaml}
- {scene: cap_locked.yaml, note: 'the cap locked'}

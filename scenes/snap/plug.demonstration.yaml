kind: demonstration
description: 'a plug pushed into its housing until its two cantilever hooks snap into the windows of its walls'
states:
- {scene: plug_waiting.yaml}
- {scene: plug_seated.yaml, note: 'the plug snapped in'}

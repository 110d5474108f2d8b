kind: demonstration
description: 'a bolt into an unthreaded hole: no bolt-nut mate, the plain insert'
states:
- {scene: bolt_waiting.yaml}
- {scene: bolt_in_unthreaded_hole.yaml, note: 'a bolt into an unthreaded hole: no bolt-nut mate, the plain insert'}

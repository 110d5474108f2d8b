kind: demonstration
description: 'a knob turned a quarter turn on its shaft, in place: not lifted off nor carried'
states:
- {scene: knob_on_shaft.yaml}
- {scene: knob_turned.yaml, note: 'the knob turned 90 degrees about its shaft'}

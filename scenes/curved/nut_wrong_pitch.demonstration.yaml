kind: demonstration
description: 'a nut of the wrong pitch onto a stud: no bolt-nut mate, and the explanation says why'
states:
- {scene: nut_wrong_pitch_waiting.yaml}
- {scene: nut_wrong_pitch_on_stud.yaml, note: 'a nut of the wrong pitch onto a stud: no bolt-nut mate, and the explanation
    says why'}

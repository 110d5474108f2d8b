kind: demonstration
description: '000 section 4: the bar across two bodies, a bolt into a body, a head over the bar'
states:
- {scene: s0_parts_waiting.yaml, note: the two bodies on the table; the bar and a bolt on the part table}
- {scene: s1_bar_across_bodies.yaml, manipulated: bar, note: '000 Figures 6-7: the bar put across the two bodies''
    cradles (3d-s to 3d-d, PC-NC)'}
- {scene: s2_bolt_into_body.yaml, manipulated: bolt, note: '000 Figure 11: a bolt screwed into body-1 until its
    head seats (bolt-nut, 3d-h)'}
- {scene: s3_head_onto_body.yaml, manipulated: head, note: 'a head put over the bar onto body-2, its cradle on the
    bar (3d-s to 3d-d, NC-PC and PL-PL)'}

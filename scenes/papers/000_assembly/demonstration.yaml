kind: demonstration
description: '000 section 4: two bodies, two heads, one bar and four nuts (Figure 11''s assembly)'
states:
- {scene: s0_parts_waiting.yaml, note: 'two bodies with threaded studs on the table; the bar, two heads and four
    nuts on the part table'}
- {scene: s1_bar.yaml, manipulated: bar, note: '000 Figures 6-7: the bar across the two bodies'' cradles (3d-d,
    PC-NC)'}
- {scene: s2_head-1.yaml, manipulated: head-1, note: 'head-1 over body-1''s studs onto the bar (3d-h: over the studs,
    then down)'}
- {scene: s3_head-2.yaml, manipulated: head-2, note: head-2 over body-2's studs onto the bar}
- {scene: s4_nut-1.yaml, manipulated: nut-1, note: 'nut-1 screwed onto a stud of body-1 (bolt-nut, the nut manipulated)'}
- {scene: s5_nut-2.yaml, manipulated: nut-2, note: nut-2 screwed onto body-1's other stud}
- {scene: s6_nut-3.yaml, manipulated: nut-3, note: nut-3 screwed onto a stud of body-2}
- {scene: s7_nut-4.yaml, manipulated: nut-4, note: nut-4 screwed onto body-2's other stud}

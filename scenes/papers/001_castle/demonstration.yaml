kind: demonstration
description: '001 section 4: the castle on the table, the block beside it, the stick into the block'
states:
- {scene: s0_parts_waiting.yaml, note: 'the castle, the block and the stick wait on the part table'}
- {scene: s1_castle_on_table.yaml, manipulated: castle, note: '001 Figure 14: the castle put on the table (3d-s
    to 3d-a)'}
- {scene: s2_block_against_castle.yaml, manipulated: block, note: the block put on the table against the castle's
    side (3d-s to 3d-c)}
- {scene: s3_stick_in_block.yaml, manipulated: stick, note: '001 Figure 16: the stick inserted into the block''s
    hole (3d-s to 3d-e)'}

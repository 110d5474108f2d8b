"""Observation: from the frames of a recorded demonstration to world states
(000 and 001, the papers' first half). Arrays in, world states out; the
recording is read and written by :mod:`apo_kb.files.recording_files`."""

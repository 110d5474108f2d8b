"""Files: knowledge, scenes and demonstrations read from disk, with their caches.

The one layer that reads files and environment variables; the façade
(:mod:`apo_kb.facade`) and the command line use it.
"""

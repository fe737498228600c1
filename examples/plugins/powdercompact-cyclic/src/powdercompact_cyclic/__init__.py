"""Example plugin for powdercompact: closed-die compaction with unload-reload loops."""

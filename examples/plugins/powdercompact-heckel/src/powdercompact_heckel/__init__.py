"""Example plugin for powdercompact: Heckel's compaction equation as a comparator model."""

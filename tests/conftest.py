"""Test-session set-up shared by every module.

``make test`` runs the modules on parallel workers (``-n logical --dist loadfile``: one module
stays on one worker, so its module-scoped runs are made once). The modules whose set-up runs the
level-3 validation scenes are queued first, so that no worker is left with one of them at the
end while the others are idle.
"""

LONG_FIRST = ("test_validation_paths.py", "test_validation_yield.py",
              "test_validation_uniaxial.py", "test_studies.py", "test_paper.py",
              "test_scene_fuzz.py", "test_paper_quick.py")


def pytest_collection_modifyitems(config, items):
    """The long modules first, in LONG_FIRST's order; the others keep their order."""
    rank = {name: i for i, name in enumerate(LONG_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))

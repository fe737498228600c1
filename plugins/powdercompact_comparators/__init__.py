"""Built-in comparator models, registered through entry points exactly as a third party's.

laptev (eq. 8), helle (eqs. 9-12), fleck (eq. 15), gurson (eq. 16), hertz (elastic contact);
equation numbers are those of Ogbonna and Fleck (1995).
"""

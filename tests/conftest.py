"""Settings shared by the whole suite.

Property-based tests are derandomized: hypothesis (and schemathesis, which generates through it)
draws the same examples on every run, so a failure repeats on every machine until it is fixed.
"""

from hypothesis import settings

settings.register_profile("sortie", derandomize=True, database=None, deadline=None, print_blob=True)
settings.load_profile("sortie")

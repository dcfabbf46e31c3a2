"""Makes the shared reference graphs (``tests/support/reference_graphs.py``) importable from every test.

Only ``tests/support`` goes on ``sys.path``: ``tests/`` itself holds folders named like the
packages (``bondgraph``, ``codegen``, ``models``), which would shadow an editable install.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / "support"))

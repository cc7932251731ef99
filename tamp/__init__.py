"""toolnet-tamp: task-and-motion planning with learned tool prediction.

This package is the symbolic layer and the user's entry points; it never
imports pydrake or torch at import time.
"""

__version__ = "0.1.0"

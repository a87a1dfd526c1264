"""quell from Python: optimal actuator placement for LQR vibration suppression.

The Rust crates of quell as a library: the control toolbox calls
(``zoh``, ``dlqr``, ``dare``, in python-control's conventions), whole
studies (``run_study``, ``Study``) and plug-ins written in Python (a search
strategy for ``Study.run``, criteria for ``Study.add_criterion``).
See docs/python.md.
"""

from ._quell import (
    ConfigError,
    CriterionInput,
    Design,
    Model,
    QuellError,
    RiccatiError,
    Space,
    Study,
    __version__,
    dare,
    dlqr,
    run_study,
    zoh,
)

__all__ = [
    "ConfigError",
    "CriterionInput",
    "Design",
    "Model",
    "QuellError",
    "RiccatiError",
    "Space",
    "Study",
    "__version__",
    "dare",
    "dlqr",
    "run_study",
    "zoh",
]

"""The physics core: the model's parameters, the compiled step kernels, the
reference simulator. Nothing here knows of Gymnasium."""
# Before any kernel is decorated: numba's cache must follow every kernel file
# (kernel_cache.py says why).
from .kernel_cache import install as _install_kernel_cache

_install_kernel_cache()

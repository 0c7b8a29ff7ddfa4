"""cooplift's ground station. Importing it keeps the compiled kernels in a cache folder
of this version of the sources (``gcs.kernel_cache``)."""

from .kernel_cache import use_versioned_cache

use_versioned_cache()

# Filled in by the module.

"""Generated kernels (see yieldphonon.codegen). Do not edit."""

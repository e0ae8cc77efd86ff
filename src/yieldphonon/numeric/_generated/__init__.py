"""Generated kernels (written by `yieldphonon codegen` from yieldphonon.symbolic). Do not edit."""

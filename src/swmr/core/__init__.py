"""The control core: the model, the parameters and the stages of the step (Fig. 2), each
mirrored name for name by the compiled core (``cpp/``). Imports nothing outside this package.
"""

__all__: list[str] = []  # the modules are imported by their full names

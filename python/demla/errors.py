"""demla's exceptions: input a run cannot use, with the key or option it concerns."""


class InputError(ValueError):
    """Input a demla function cannot use: the message the command line prints for it, and
    ``key``, the keyword, scene-file key (dotted, e.g. ``cliff.lambda``) or option it concerns
    ("" when the message names a file instead). Nothing was run or written."""

    def __init__(self, message, key=""):
        super().__init__(message)
        self.key = key

    def __reduce__(self):  # picklable with its key (Dask and process pools send exceptions back)
        return (InputError, (str(self), self.key))

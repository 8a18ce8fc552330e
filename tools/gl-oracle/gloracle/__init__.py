"""The GL oracle's modules (see ../README.md): an independent OpenGL
implementation of glint's shading contract, its texture part, spot lights,
the orthographic camera and scene-supplied GLSL programs."""


class OracleError(Exception):
    """A bad input: the message names the file and the item."""


NO_TRIANGLE = 4294967295
SHADINGS = ("flat", "gouraud", "phong")


def warn(message):
    import sys

    print(f"gl-oracle: warning: {message}", file=sys.stderr)

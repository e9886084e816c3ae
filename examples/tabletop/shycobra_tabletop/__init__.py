"""A tutorial world for shycobra (docs/tutorial-world.md): a two-joint arm on a tabletop
carries a block over a wall. Installed as its own distribution, it reaches shycobra through
entry points (pyproject.toml): the world class, its constraint functions, its generators."""

__version__ = "0.1.0"

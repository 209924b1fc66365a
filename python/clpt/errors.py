"""The exceptions of the ``clpt`` package: both are ``ValueError`` subclasses."""


class ClptError(ValueError):
    """Refused input or a failed computation; the message names what and the allowed range."""


class ScenarioError(ClptError):
    """A scenario is refused; ``field`` is the JSON path of the value at fault (e.g. ``speed_m_s``)."""

    def __init__(self, message, field=None):
        super().__init__(message)
        self.field = field

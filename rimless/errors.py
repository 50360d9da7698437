"""The one exception users catch."""
from __future__ import annotations


class GaitError(ValueError):
    """An input for which no valid gait (or no valid parameter set) exists.

    `reason` is the violated condition's identifier (e.g. "SETTLING_TIME", "FALLS_BACK"), the same
    name as the C status enum without its RIMLESS_ERR_ prefix; the message says it in words, with
    the values involved.
    """

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason

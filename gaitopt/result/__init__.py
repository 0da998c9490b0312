"""The result file of a solve: typed, versioned, validated (:class:`~gaitopt.result.file.ResultFile`)."""

from gaitopt.result.file import SCHEMA_VERSION, ResultFile

__all__ = ["ResultFile", "SCHEMA_VERSION"]

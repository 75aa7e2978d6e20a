"""The one exception the client raises."""
import grpc

__all__ = ["FringeError"]


class FringeError(Exception):
    """A refused or failed call: `code` is the gRPC status (grpc.StatusCode),
    `message` the server's text, which names the field and the limit
    (``INVALID_ARGUMENT: sensor.pixelsX must be 1..16384, got 0``). Errors
    found before sending (an unknown scene field, an unreadable mask file)
    carry the code the server would have given."""

    def __init__(self, code, message):
        super().__init__(code, message)  # args: pickles (multiprocessing, joblib)
        self.code = code
        self.message = message

    def __str__(self):
        return "%s: %s" % (self.code.name, self.message)

    @property
    def code_name(self):
        """The status code's name, e.g. "INVALID_ARGUMENT"."""
        return self.code.name

    @classmethod
    def from_rpc(cls, error):
        """The FringeError of a grpc.RpcError raised by a call."""
        code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
        details = error.details() if hasattr(error, "details") else str(error)
        return cls(code or grpc.StatusCode.UNKNOWN, details or "")

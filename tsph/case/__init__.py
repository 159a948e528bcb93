"""The case: a TOML file on disk -> one validated, typed, immutable `Case` (`sections`: every
field declared once, with its default, range and meaning; `schema`: the generic checker those
declarations are built on; `format`: the case-file reference page written from them)."""
from .sections import Case, bundled_cases, case_from_dict, case_to_dict, load_case

__all__ = ["Case", "bundled_cases", "case_from_dict", "case_to_dict", "load_case"]

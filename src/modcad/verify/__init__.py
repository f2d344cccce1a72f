"""Verification: one file a check, one report type, and :func:`verify` that runs them all."""

from modcad.verify.report import Finding, Report
from modcad.verify.verify import verify, verify_state

__all__ = ["Finding", "Report", "verify", "verify_state"]

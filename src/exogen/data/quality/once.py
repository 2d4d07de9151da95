"""The findings of each frame (and each participant's frames) computed once per process.

A main job runs three studies on the same recordings (the study, then its unseen-task
answer's two candidates), and a sensitivity grid one per variant; each study assesses
the frames it loaded. The checks read only the frame, so findings are kept by what they
were computed from: the frame's content digest (``exogen.data.digest``, which a changed
value, column or source changes) and the limits. A frame equal to one assessed before
gets the same findings without a check running again.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable

from exogen.data.quality.findings import Finding

#: entries a memo holds before it starts again (a study holds a few dozen; each entry is
#: a short list of findings)
MEMO_LIMIT = 4096


class FindingsMemo:
    """Findings by key (what they were computed from), each computed once."""

    def __init__(self, limit: int = MEMO_LIMIT) -> None:
        self.limit = limit
        self._findings: dict[Hashable, tuple[Finding, ...]] = {}

    def findings(self, key: Hashable, assess: Callable[[], list[Finding]]) -> list[Finding]:
        """The findings of ``key``: ``assess()``'s the first time, kept for the next."""
        known = self._findings.get(key)
        if known is None:
            if len(self._findings) >= self.limit:
                self._findings.clear()
            known = self._findings[key] = tuple(assess())
        return list(known)


#: the findings of this process's frames (``assess.assess_frames``)
ASSESSED = FindingsMemo()

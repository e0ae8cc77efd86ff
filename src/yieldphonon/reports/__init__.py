"""Reports: the paper once (:mod:`.paper`), ``report.md`` (:mod:`.report`), the reproduce manifest
(:mod:`.manifest`), the work-precision report (:mod:`.work_precision`) and Markdown helpers (:mod:`.markdown`).

None of them imports SymPy at module level (the work-precision report takes the
order-3 series from the symbolic cache on request only) or sets a matplotlib backend.
"""

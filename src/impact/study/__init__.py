"""The blind pairwise user study of the paper (Sec. V-E, Figs. 8-9), as a website.

`build.py` pairs each provider-cost method's trial videos with its collision-free
counterpart's and copies them under opaque names beside a server-side manifest
(`manifest.py`); `app.py` serves the study (FastAPI), `store.py` keeps the answers (SQLite),
`stats.py` and `chart.py` make the Fig. 9 chart on `/admin`; `commands.py` adds
`impact study build` and `impact study serve`.
"""

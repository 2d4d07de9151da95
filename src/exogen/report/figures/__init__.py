"""The report's figures (matplotlib, Agg), one module per figure family: the paper's
Fig. 3 (``trials``), Fig. 4 (``graphs``), Figs. 5-6 (``bars``), heat-maps of the transfer
matrices (``matrices``), our numbers beside the paper's (``comparison``) and the
sensitivity grid (``sensitivity``); ``style`` holds what they share and ``files`` writes
them.

Every figure must survive greyscale print: tasks differ by hatch, line style and marker as
well as by grey level, and a negative R^2 is drawn dashed (edges) or hatched (cells), since
a diverging colour map alone maps both of its ends to dark grey. Colour is clipped to
[-100, 100] so one very negative cell does not wash out the rest; labels show true values.

Figures are built on ``matplotlib.figure.Figure`` directly, never through pyplot, so no
global state or interactive backend is involved (PNG is rendered by Agg).
"""

"""Benchmarks (``softinduct bench``): each module's ``main(argv)`` prints a table of figures with
units (and baselines measured in the same run, with ratios) and returns them as a dict."""

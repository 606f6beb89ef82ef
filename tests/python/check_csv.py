"""Loads an export's CSV tables with pandas and prints what it found.

python check_csv.py DIR: the index frames.csv (its columns and rows), and for each frame's
table its columns, its row count and its first row. Floating-point numbers are printed as
Python's repr in strings, which read back to their bits (a JSON number need not).
"""

import json
import os
import sys

import pandas as pd


def exact(x):
    """A float as the text that reads back to it, an integer as itself."""
    return repr(float(x)) if isinstance(x, float) else int(x)


directory = sys.argv[1]
index = pd.read_csv(os.path.join(directory, "frames.csv"))
tables = []
for file in index["file"]:
    t = pd.read_csv(os.path.join(directory, file))
    tables.append(dict(file=file, columns=list(t.columns), rows=len(t),
                       first={k: exact(v) for k, v in t.iloc[0].items()} if len(t) else None))
records = [{k: v if isinstance(v, str) else exact(v) for k, v in r.items()}
           for r in index.to_dict("records")]
json.dump(dict(index_columns=list(index.columns), index=records, tables=tables), sys.stdout)

"""
# Change a drill and write your own drill file

A drill file names a `base` set and gives only what differs. Here we make a variant of the
reference drill with a longer return-signal advance and a higher HP accumulator pre-charge,
save it as a file, load it back, and compare its blows and pressures with the reference.
"""

# %%
# ## Look at what you are changing
#
# Every parameter has a canonical name with its SI unit (`return_signal_position_m`), and the
# paper's parameters a symbol too (`S_R`), whose bare numbers are in the display unit (mm).
# In Jupyter a parameter set shows itself as a table; here the two we change:
import matplotlib.pyplot as plt

import rockdrill as rd

reference = rd.load_params("reference")
print(reference)
table = reference.table().set_index("name")
print(table.loc[["return_signal_position_m", "hp_precharge_Pa"], ["symbol", "value", "unit", "provenance"]])

# %%
# ## Write the file
#
# Three lines: a name, a base, and the changes. Values may carry any unit of the right kind.
from pathlib import Path

Path("longer_advance.toml").write_text('name = "longer-advance"\nbase = "reference"\n'
                                       'parameters = { S_R = "30.5 mm", P_H = "80 bar" }\n')
mine = rd.load_params("longer_advance.toml")
print(mine)
print({n: (reference[n], mine[n]) for n in mine if mine[n] != reference[n]})

# %%
# A mistake is refused in one line that names the parameter, its value and the rule:
try:
    reference.replace(S_R="80 mm")
except rd.ParameterError as e:
    print(e)

# %%
# ## Simulate both
#
# Each run stops once its blows are steady. The command line does the same with
# `rockdrill simulate longer_advance.toml --until-steady`.
runs = {p.name: rd.simulate(p, stop_at_steady=True) for p in (reference, mine)}
for name, r in runs.items():
    print(r)

# %%
# ## Compare the pressures over the last cycles
#
# `plot_pressures` draws the front and rear chamber pressures; passing `ax=` and `label=`
# overlays two runs.
fig, ax = plt.subplots(figsize=(8, 4))
for name, r in runs.items():
    rd.plots.plot_pressures(r, ax=ax, label=name, chambers=("front", "rear"))
plt.show()

# %%
# ## A complete file to edit
#
# `to_toml` (or `rockdrill params --toml --set ... --out FILE`) writes every parameter of a set
# with its symbol, meaning and rule as a comment, a starting point for a drill of your own:
text = mine.to_toml()
Path("longer_advance_full.toml").write_text(text)
print("\n".join(text.splitlines()[:14]))
assert rd.load_params("longer_advance_full.toml").vector() == mine.vector()

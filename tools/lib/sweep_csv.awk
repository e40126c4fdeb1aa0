# Functions shared by the tools that read formation_sweep's sweep.csv
# (tools/sweep-table, tools/reproduce): an RFC 4180 line split, a column's
# values and their median. Loaded with `awk -f tools/lib/sweep_csv.awk -f PROGRAM`.

# Splits one RFC 4180 line into f[1..n]; returns n.
function split_csv(line, f,    n, i, c, field, quoted) {
  n = 0; field = ""; quoted = 0
  for (i = 1; i <= length(line); ++i) {
    c = substr(line, i, 1)
    if (quoted) {
      if (c == "\"" && substr(line, i + 1, 1) == "\"") { field = field "\""; ++i }
      else if (c == "\"") quoted = 0
      else field = field c
    } else if (c == "\"") quoted = 1
    else if (c == ",") { f[++n] = field; field = "" }
    else field = field c
  }
  f[++n] = field
  return n
}

# Insertion sort of a[1..n], ascending (a sweep has tens of rows).
function sort_values(a, n,    i, j, t) {
  for (i = 2; i <= n; ++i) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; --j) a[j + 1] = a[j]; a[j + 1] = t }
}

# The median of the sorted v[1..n] (n >= 1).
function median_of(v, n) {
  return (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
}

# Reads the header (call on NR == 1): col[name] = index.
function read_header(line,    h, n, i) {
  n = split_csv(line, h)
  for (i = 1; i <= n; ++i) col[h[i]] = i
}

# Files the row (every other line): value[rows, k].
function read_row(line,    f, n, i) {
  ++rows; n = split_csv(line, f)
  for (i = 1; i <= n; ++i) value[rows, i] = f[i]
}

# The non-empty numeric values of column `name` into v[1..n], sorted; returns n
# (0 when the column is absent).
function column_values(name, v,    k, n, i) {
  if (!(name in col)) return 0
  k = col[name]; n = 0
  for (i = 1; i <= rows; ++i) if (value[i, k] != "") v[++n] = value[i, k] + 0
  sort_values(v, n)
  return n
}

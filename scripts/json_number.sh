# Sourced by the table scripts: json_number FILE KEY prints the first value of "KEY": in FILE
# (empty when the file or the key is missing).
json_number() { sed -n "s/.*\"$2\": *\([-0-9.eE+]*\).*/\1/p" "$1" | head -n 1; }

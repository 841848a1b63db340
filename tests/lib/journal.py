"""A checkpoint journal's rows, for tests (the layout is src/cluster/journal.h's: three text
lines, then records of "ROW1", int32 row, uint64 checksum, W RGB floats, W origins).

  journal.py rows FILE             the rows it holds, one per line
  journal.py drop FILE OUT ROW...  a copy without the records of those rows
"""
import struct
import sys


def split(data):
    lines = data.split(b"\n", 3)
    header = b"\n".join(lines[:3]) + b"\n"
    width = int(lines[1].split()[0].split(b"=")[1])
    record = 16 + 13 * width
    body = lines[3]
    records = [body[i:i + record] for i in range(0, len(body) - record + 1, record)]
    return header, [r for r in records if r[:4] == b"ROW1"]


def row_of(record):
    return struct.unpack_from("<i", record, 4)[0]


def main():
    what, path = sys.argv[1], sys.argv[2]
    header, records = split(open(path, "rb").read())
    if what == "rows":
        for r in sorted({row_of(r) for r in records}):
            print(r)
    elif what == "drop":
        dropped = {int(r) for r in sys.argv[4:]}
        with open(sys.argv[3], "wb") as out:
            out.write(header)
            for r in records:
                if row_of(r) not in dropped:
                    out.write(r)
    else:
        sys.exit("journal.py: rows or drop")


main()

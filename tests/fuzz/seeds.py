#!/usr/bin/env python3
"""seeds.py - write the seed corpus of tests/fuzz/corpus/ (run from anywhere).

The seeds are small, valid-looking inputs for each target, so that the
fuzzer starts from the shapes real clients and map files have instead of
having to discover them: a real telnet client's negotiation cut in pieces,
netcat keys, NAWS with doubled IAC, endless subnegotiations; every map of
maps/ that fits and one file per map error; encoder frame pairs in every
mode; HAProxy's own PROXY headers and one of each kind of bad header; lines
typed into the line editor with edits, escape sequences and kitty keys;
two players' sessions from the name prompt on (names taken and kept, chat
bursts, keys of play).  Re-running it rewrites the same files (the fuzzers' own finds are
kept in build/fuzz/corpus/, not here).
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
IAC, DONT, DO, WONT, WILL, SB, SE, IP = 255, 254, 253, 252, 251, 250, 240, 244
ECHO, SGA, TTYPE, NAWS, TSPEED, LINEMODE, NEWENV = 1, 3, 24, 31, 32, 34, 39


def put(target, name, data):
    d = os.path.join(HERE, 'corpus', target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(bytes(data))


def telnet(name, stream, splits=(), start=True):
    head = [len(splits) | (0 if start else 0x10)] + list(splits)
    put('telnet', name, head + list(stream))


def naws(w, h):
    body = []
    for v in (w >> 8, w & 255, h >> 8, h & 255):
        body += [v, IAC] if v == IAC else [v]
    return [IAC, SB, NAWS] + body + [IAC, SE]


inetutils = ([IAC, DO, ECHO, IAC, DO, SGA, IAC, WILL, NAWS] + naws(100, 30) +
             [IAC, WILL, TTYPE, IAC, SB, TTYPE, 0] + list(b'XTERM-256COLOR') +
             [IAC, SE] + list(b'www\x1b[A\x1bOD,.r\x0cq'))
telnet('inetutils', inetutils)
telnet('inetutils-split', inetutils, splits=(1, 1, 1, 2, 3, 5, 8, 13))
telnet('inetutils-bytes', inetutils, splits=(1,) * 15)
telnet('netcat', b'wwwddd\nsss\r\naaa\r\x00q\n', start=False)
telnet('putty', [IAC, WILL, NAWS, IAC, WILL, TSPEED, IAC, WILL, TTYPE,
                 IAC, WILL, NEWENV, IAC, DO, ECHO, IAC, WILL, LINEMODE] +
       naws(80, 24) + [IAC, SB, TTYPE, 0] + list(b'xterm') + [IAC, SE] +
       list(b'w\r\n') + [IAC, IP])
telnet('naws-iac', naws(255, 255) + naws(0, 0) + naws(1, 1) +
       naws(65535, 65535) + naws(511, 200), splits=(4, 1, 3))
telnet('sb-endless', [IAC, SB, NAWS] + [7] * 300 + list(b'wasd'))
telnet('sb-oversize', [IAC, SB, TTYPE, 0] + [65] * 100 + [IAC, SE] +
       [IAC, SB, NAWS, 0, 80, IAC, WILL, SGA, IAC, SE])
telnet('option-flood', sum(([IAC, v, o] for o in range(0, 256, 7)
                            for v in (WILL, DO, WONT, DONT)), []))
telnet('refuse-again', [IAC, WILL, LINEMODE] * 4 + [IAC, DO, 200] * 3 +
       [IAC, DONT, ECHO, IAC, DO, ECHO, IAC, WONT, TTYPE, IAC, WILL, TTYPE])
telnet('keys-escapes', b'\x1b[1;5C\x1b[?1;2c\x1b[2~\x1b\x1b[B\x1bOP'
       b'\x1b[' + b'1' * 20 + b'A\x1bx\x03', splits=(2, 1, 1, 7))
telnet('cr-split', b'a\r\x00b\r\nc\rd\ne\r', splits=(2, 1, 3, 1))
telnet('keys-kitty', b'\x1b[?31u\x1b[97u\x1b[97;1:2u\x1b[97;1:3u'
       b'\x1b[97;2;65u\x1b[99;5u\x1b[1;1:3A\x1b[13;1:3u\x1b[27u\x1b[57414u'
       b'\x1b[49:33;2u\x1b[0;;65u\x1b[1089::99;5u\x1b[3;1:3~',
       splits=(3, 5, 1, 8))
telnet('keys-cpr', b'\x1b[12;40R\x1b[1;5R\x1b[65535;65535R\x1b[0;1R'
       b'\x1b[?12;40R', splits=(4, 4))
telnet('keys-named', b'\x1b[H\x1bOF\x1b[3~\x1b[5;2~\x1b[15~\x1b[24~\x1b[[A'
       b'\x1b[Z\x1bOM\x1bOp\x1b\x1b\x1bw\r\t\x7f\x08\x15\x1b',
       splits=(1, 1, 1, 1))

def mapfile(name, text):
    put('map', name, text if isinstance(text, bytes) else text.encode())

for fn in sorted(os.listdir(os.path.join(ROOT, 'maps'))):
    p = os.path.join(ROOT, 'maps', fn)
    if fn.endswith('.map') and os.path.getsize(p) <= 16384:
        with open(p, 'rb') as f:
            mapfile(fn, f.read())
with open(os.path.join(ROOT, 'tests/integration/maps/room.map'), 'rb') as f:
    room = f.read()
mapfile('room.map', room)
mapfile('room-crlf.map', room.replace(b'\n', b'\r\n'))
mapfile('good-min', '3 3\n###\n#S#\n###\n')
mapfile('good-comments', '; c\n\n  5\t3  \n; mid\n#####\n#.S.#\n#####\n\n; end')
mapfile('short-row', '4 3\n####\n#S\n####\n')
mapfile('long-row', '3 3\n###\n#S##\n###\n')
mapfile('bad-char', '3 3\n###\n#x#\n###\n')
mapfile('bad-header', '3x3\n###\n#S#\n###\n')
mapfile('header-junk', '3 3 3\n###\n#S#\n###\n')
mapfile('header-long', '0000000000003 3\n')
mapfile('size-range', '2 5000\n')
mapfile('nul', '3 3\n###\n#\x00#\n###\n')
mapfile('missing-rows', '3 3\n###\n#S#\n')
mapfile('extra-rows', '3 3\n###\n#S#\n###\n###\n')
mapfile('no-floor', '3 3\n###\n###\n###\n')
mapfile('empty', '')
mapfile('no-header', '; only a comment\n\n')

def encode(name, w, h, mode, style=0, short=False, room=0, body=b''):
    if w <= 40 and h <= 16:
        size = [w - 1, h - 1, 0]
    else:
        size = [(w - 1) >> 2 & 255, (h - 1) >> 2 & 255,
                0xf0 | ((w - 1) & 3) | ((h - 1) & 3) << 2]
    head = size + [mode | style << 3 | (0x20 if short else 0), room >> 8,
                   room & 255]
    put('encode', name, head + list(body))

body = bytes(range(32, 127)) * 2
encode('session-40x16', 40, 16, 0, 0, False, 0, body + b'\x00\x10A\x09' * 8)
encode('session-short', 39, 15, 1, 0, True, 1234, body + b'\x01\x00B\x0d' * 8)
encode('independent', 40, 12, 2, 1, False, 0, body + bytes(range(200)))
encode('runs', 40, 16, 3, 2, True, 777, body + b'\x00\x05\x30x\x07' * 10)
encode('scroll', 30, 12, 0, 3, False, 0, body * 2)
encode('unknown', 30, 10, 4, 0, True, 0x1ff, body + b'\x00\x00Z\x3f')
encode('full', 33, 7, 5, 1, False, 0, body)
encode('full-naive', 17, 5, 6, 1, True, 99, body)
encode('clear', 25, 9, 7, 0, False, 0, body + b'\x00\x01Q\x00')
encode('one-cell', 1, 1, 0, 0, True, 5, b'AaBb')
encode('last-column', 5, 3, 0, 0, False, 0, b'  ' * 15 + b'\x00\x04X\x01')
encode('tall', 4, 1000, 0, 0, False, 0, b'ab' * 10 + b'\x03\xe0Z\x02')
encode('wide', 1000, 4, 4, 0, False, 0, b'cd' * 10 + b'\x0b\xb0Z\x02')
encode('bad-chars', 10, 4, 0, 1, False, 0, bytes(range(0xc0, 0x100)) * 2)


# --- PROXY protocol headers (fuzz_proxy) ------------------------------------
# The hap-* ones are HAProxy 2.6.12's own bytes, captured on loopback (see
# tests/unit/test_proxy.c), each followed by the client's first byte.
V2SIG = bytes([0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49,
               0x54, 0x0a])


def proxy(name, data):
    put('proxy', name, data)


def v2(ver_cmd, fam, body):
    return V2SIG + bytes([ver_cmd, fam, len(body) >> 8, len(body) & 255]) + body


proxy('hap-v1-ipv4', b'PROXY TCP4 127.0.0.1 127.0.0.1 45464 47101\r\nw')
proxy('hap-v1-ipv6', b'PROXY TCP6 ::1 ::1 53868 47101\r\nw')
proxy('hap-v1-mapped',
      b'PROXY TCP6 ::ffff:127.0.0.1 ::ffff:127.0.0.1 57040 47103\r\nw')
proxy('hap-v1-check', b'PROXY TCP4 127.0.0.1 127.0.0.1 55304 47111\r\n')
proxy('hap-v2-ipv4', v2(0x21, 0x11, bytes.fromhex('7f0000017f0000019b16b7fe'))
      + b'w')
proxy('hap-v2-ipv6', v2(0x21, 0x21, bytes(15) + b'\x01' + bytes(15) +
                        b'\x01' + bytes.fromhex('9f1eb7fe')) + b'w')
proxy('hap-v2-mapped', v2(0x21, 0x21, (bytes(10) + b'\xff\xff\x7f\0\0\x01') * 2
                          + bytes.fromhex('a024b800')) + b'w')
proxy('hap-v2-check', v2(0x20, 0x00, b''))
proxy('v1-unknown', b'PROXY UNKNOWN\r\n')
proxy('v1-unknown-long', b'PROXY UNKNOWN ' + b'ffff:' * 7 + b'ffff ' +
      b'ffff:' * 7 + b'ffff 65535 65535\r\n')
proxy('v1-tcp6-max', b'PROXY TCP6 ' + b'ffff:' * 7 + b'ffff ' + b'ffff:' * 7 +
      b'ffff 65535 65535\r\n')
proxy('v1-tcp4-max',
      b'PROXY TCP4 255.255.255.255 255.255.255.255 65535 65535\r\n')
proxy('v1-zeros', b'PROXY TCP4 0.0.0.0 0.0.0.0 0 0\r\n')
proxy('v1-bad-zero', b'PROXY TCP4 01.2.3.4 5.6.7.8 1 2\r\n')
proxy('v1-bad-lf', b'PROXY TCP4 1.2.3.4 5.6.7.8 1 2\n')
proxy('v1-bad-long', b'PROXY UNKNOWN ' + b'x' * 120)
proxy('v1-bad-port', b'PROXY TCP6 ::1 ::1 65536 1\r\n')
proxy('v2-tlvs', v2(0x21, 0x11, bytes.fromhex('c0000201c6336407c8220913') +
                    b'\x04\x00\x00\x01\x00\x03w3d\x03\x00\x04\x01\x02\x03\x04'
                    b'\x05\x00\x08uniqueid'))
proxy('v2-local-tlv', v2(0x20, 0x00, b'\x03\x00\x04\0\0\0\0'))
proxy('v2-unix', v2(0x21, 0x31, b'/tmp/a'.ljust(108, b'\0') +
                    b'/tmp/b'.ljust(108, b'\0')))
proxy('v2-udp6', v2(0x21, 0x22, bytes(36)))
proxy('v2-unspec', v2(0x21, 0x00, b''))
proxy('v2-bad-tlv', v2(0x21, 0x11, bytes(12) + b'\x01\x00\x09ab'))
proxy('v2-bad-len', v2(0x21, 0x21, bytes(35)))
proxy('v2-bad-family', v2(0x21, 0x41, bytes(12)))
proxy('v2-bad-version', v2(0x11, 0x11, bytes(12)))
proxy('v2-huge', V2SIG + b'\x21\x11\xff\xff' + bytes(64))


# --- the line editor (fuzz_lineedit) ----------------------------------------
# data[0]: low 3 bits the cap (1, 2, 16, 64, 200, 255, 255, 16), high 4 bits
# the number of read lengths that follow.


def lineedit(name, text, cap=3, splits=()):
    put('lineedit', name, [cap | len(splits) << 4] + list(splits) +
        list(text))


lineedit('name', b'brave-otter\r')
lineedit('chat', b'gg wp\r\nnice shot!\r', cap=4)
lineedit('edits', b'helo\x7f\x7flo\x15hello\x08o\r', splits=(1, 2, 3))
lineedit('escapes', b'ab\x1b[Dcd\x1bOA\x1b[3~\x1b[1;5Cef\x1bx\r',
         splits=(3, 1, 1, 1, 4))
lineedit('kitty', b'\x1b[97u\x1b[97;1:2u\x1b[97;1:3u\x1b[97;2;65u'
         b'\x1b[117;5u\x1b[13u\x1b[127u\x1b[27u', splits=(5, 7))
lineedit('cancel', b'typing\x1b\x1bmore\x1b', cap=2)
lineedit('full', b'x' * 300 + b'\x7fy\r', cap=5)
lineedit('tiny', b'abc\x7fd\r', cap=0)
lineedit('paste', b'\x1b[200~pasted text\x1b[201~\r', splits=(2,))
lineedit('bytes', bytes(range(256)), cap=5, splits=(1,) * 15)
lineedit('utf8', 'zoë → ok\r'.encode(), cap=3)


# --- two players' sessions (fuzz_session) ------------------------------------
# A read: a header byte (length 0..63, bit 6 player B, bit 7 the clock on
# by 3 s and a tick), then its bytes.


def session(name, reads):
    data = []
    for who, later, b in reads:
        for i in range(0, max(len(b), 1), 63):
            part = b[i:i + 63]
            data += [len(part) | (0x40 if who else 0) |
                     (0x80 if later and i == 0 else 0)] + list(part)
    put('session', name, data)


session('names', [(0, 0, b'bob\r'), (1, 0, b'\r')])
session('taken', [(0, 0, b'Alice\r'), (1, 0, b'\r'), (0, 0, b'\x15carol\r')])
session('generated', [(0, 0, b'\x1b'), (1, 1, b'\x15\r')])
session('refused', [(0, 0, b'a\r'), (0, 0, b'a b\r'), (0, 0, b'bot-9\r'),
                    (0, 0, b'x' * 20 + b'\r'), (0, 0, b'\x15ok\r')])
session('chat', [(0, 0, b'\r'), (1, 0, b'\r'),
                 (0, 1, b'thello \x1b[2J\x1b]0;pwn\x07 \xff there\r'),
                 (1, 0, b'tgg\r')])
session('burst', [(0, 0, b'\r')] +
        [(0, 0, b'tline %d\r' % i) for i in range(8)] +
        [(0, 1, b'tlater\r')])
session('lines', [(0, 0, b'\r'), (0, 0, b'tone\rttwo\rtthree\r')])
session('play', [(0, 0, b'\r'), (1, 0, b'\r'),
                 (0, 1, b'wwwddd\x1b[A\x1b[C,.f e'),
                 (1, 1, b'\t?\x1bmMcq\x1bn'), (0, 1, b'Q y')])
session('split', [(0, 0, b'b'), (0, 0, b'o'), (0, 0, b'b\r'),
                  (0, 0, b't'), (0, 0, b'\x1b'), (0, 0, b'[2J'),
                  (0, 0, b'hi\r')])

#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""A hostile client on the LCM wire itself: raw UDP datagrams to the udpm group, below LCM's API.

Run only inside a network namespace (lcm_netns_test.sh does): it sends to the multicast group with
TTL 0. Usage: lcm_udp_fuzz.py GROUP PORT COUNT RATE_HZ SEED   (COUNT 0: until SIGTERM)

The datagrams, in turn:
  - random bytes of random length (0..1400);
  - LCM short messages ('LC02', seqno, channel, NUL, payload) on our channels with random payloads,
    and with the channel name not terminated;
  - LCM fragments ('LC03', seqno, msg_size, fragment_offset, fragment_no, n_fragments, [channel
    NUL] data) with hostile sizes: msg_size 0 / huge, n_fragments 0 / 65535, fragment_no beyond
    n_fragments, offsets beyond msg_size, a first fragment without the channel's NUL, fragment
    streams that never complete, and first fragments whose offset near 2^32 wraps LCM 1.3.1's
    32-bit bounds check (lcm-proj/lcm PR #628: unguarded, one such datagram kills a subscriber;
    asv's udpm guard drops them).
"""
import random
import signal
import socket
import struct
import sys
import time

CHANNELS = [b"ASV_JOINT_STATE", b"ASV_JOINT_COMMAND", b"ASV_FEATURES_C1", b"ASV_FEATURES_C2",
            b"ASV_TARGET_POSE", b"ASV_SERVO_STATUS", b"ASV_IMAGE_C1"]
SHORT, FRAG = 0x4C433032, 0x4C433033


def datagrams(rng):
    seq = 0
    while True:
        seq += 1
        kind = rng.randrange(10)
        ch = rng.choice(CHANNELS)
        if kind == 0:
            yield bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 1400)))
        elif kind == 1:  # short message, random payload
            yield struct.pack(">II", SHORT, seq) + ch + b"\0" + bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 600)))
        elif kind == 2:  # short message, channel never terminated
            yield struct.pack(">II", SHORT, seq) + ch * rng.randrange(1, 40)
        elif kind == 3:  # short message, truncated header
            yield struct.pack(">I", SHORT)[: rng.randrange(1, 4)]
        elif kind == 4:  # a fragment claiming a huge or zero message
            size = rng.choice([0, 1, 0x7FFFFFFF, 0xFFFFFFFF, 300 * 1024 * 1024])
            nfrag = rng.choice([0, 1, 2, 65535])
            yield (struct.pack(">IIIIHH", FRAG, seq, size, 0, 0, nfrag) + ch + b"\0"
                   + bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 1400))))
        elif kind == 5:  # fragment number and offset beyond the message
            size = rng.randrange(1, 200000)
            yield (struct.pack(">IIIIHH", FRAG, seq, size, rng.choice([size, size + 1, 0xFFFFFFF0]),
                               rng.choice([5, 65535]), rng.choice([1, 4]))
                   + bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 1400))))
        elif kind == 6:  # first fragment without the channel's NUL
            yield struct.pack(">IIIIHH", FRAG, seq, 100000, 0, 0, 80) + ch * rng.randrange(1, 80)
        elif kind == 7:  # a fragment stream that never completes (one of n)
            size = rng.randrange(2000, 1 << 20)
            n = (size + 1399) // 1400
            yield (struct.pack(">IIIIHH", FRAG, seq, size, 0, 0, n) + ch + b"\0"
                   + bytes(rng.getrandbits(8) for _ in range(1000)))
        elif kind == 9:  # fragment 0 whose offset wraps offset + size in 32 bits
            yield (struct.pack(">IIIIHH", FRAG, seq, rng.choice([1000, 65536, 0xFFFFFFFF]),
                               rng.choice([0xFFFFFFF0, 0xFFFFFC00, 0x80000000]), 0, 2)
                   + ch + b"\0" + bytes(rng.getrandbits(8) for _ in range(rng.randrange(16, 1200))))
        else:  # a complete two-fragment message with a random body
            body = bytes(rng.getrandbits(8) for _ in range(rng.randrange(1500, 2600)))
            first = 1400 - len(ch) - 1
            yield struct.pack(">IIIIHH", FRAG, seq, len(body), 0, 0, 2) + ch + b"\0" + body[:first]
            yield struct.pack(">IIIIHH", FRAG, seq, len(body), first, 1, 2) + body[first:]


def main():
    if len(sys.argv) != 6:
        sys.exit("usage: lcm_udp_fuzz.py GROUP PORT COUNT RATE_HZ SEED")
    group, port, count, rate, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    rng = random.Random(seed)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    sent = attempts = 0
    start = time.monotonic()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(report(sent, attempts, start)))
    for d in datagrams(rng):
        if count and attempts >= count:
            break
        attempts += 1
        try:
            s.sendto(d, (group, port))
            sent += 1
        except OSError:
            pass  # a datagram the kernel refuses is not counted as sent
        ahead = attempts / rate - (time.monotonic() - start)
        if ahead > 0:
            time.sleep(ahead)
    report(sent, attempts, start)


def report(sent, attempts, start):
    print(f"lcm_udp_fuzz: sent {sent} of {attempts} datagrams in {time.monotonic() - start:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    main()

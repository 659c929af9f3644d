#!/usr/bin/env python3
"""Every motion of a mocapz archive as fixed-length windows of joint positions, fed to a
training loop: numpy only (docs/PYTHON.md).

The model is deliberately small: a linear next-frame predictor on root-relative joint
positions (the next frame's motion from this frame's pose and motion), its normal equations
gathered batch by batch and solved at the end of each epoch. The point is the data path —
decoding motions on worker threads (mocapz releases the GIL while it decodes), cutting
windows, batching — and the frames per second it sustains.

    PYTHONPATH=build/python python3 docs/examples/train_windows.py db.mcz.h5 --epochs 2
"""
import argparse
import collections
import concurrent.futures
import time

import numpy as np

import mocapz


def motions_of_one_skeleton(archive):
    """The motions whose skeleton has the most common joint count (one model, one shape)."""
    joints = {m.name: len(archive.skeleton(m.name)) for m in archive}
    common = collections.Counter(joints.values()).most_common(1)[0][0]
    return [m for m in archive if joints[m.name] == common], common


def windows(archive, motions, length, hop, threads):
    """Yields (length, joints × 3) float32 windows, root-relative, motion after motion; the
    next motions decode on `threads` worker threads meanwhile."""
    with concurrent.futures.ThreadPoolExecutor(threads) as pool:
        futures = [pool.submit(archive.positions, m.name) for m in motions]
        for future in futures:
            p = future.result()
            p = p - p[:, :1, :]  # joints relative to the root: the pose, not the path
            for start in range(0, p.shape[0] - length + 1, hop):
                yield p[start : start + length].reshape(length, -1)


def batches(stream, size):
    batch = []
    for w in stream:
        batch.append(w)
        if len(batch) == size:
            yield np.stack(batch)
            batch = []
    if batch:
        yield np.stack(batch)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("archive")
    ap.add_argument("--window", type=int, default=64, help="frames per window (default 64)")
    ap.add_argument("--hop", type=int, default=32, help="frames between window starts (default 32)")
    ap.add_argument("--batch", type=int, default=64, help="windows per batch (default 64)")
    ap.add_argument("--epochs", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2, help="decoding threads (default 2)")
    args = ap.parse_args()

    with mocapz.open(args.archive) as archive:
        motions, joints = motions_of_one_skeleton(archive)
        dims = joints * 3
        print(f"{len(motions)} of {len(archive)} motions have {joints} joints; windows of {args.window} frames")
        start = time.perf_counter()
        frames = sum(b.shape[0] * b.shape[1] for b in batches(windows(archive, motions, args.window, args.hop, args.threads), args.batch))
        seconds = time.perf_counter() - start
        print(f"data alone (decode, windows, batches): {frames} frames in {seconds:.2f} s = {frames / seconds:,.0f} frames/s")
        features = 2 * dims + 1  # pose, motion since the last frame, a constant
        weights = np.zeros((features, dims))  # next frame's motion ≈ features @ weights
        for epoch in range(args.epochs):
            start, frames, seen, loss_sum = time.perf_counter(), 0, 0, 0.0
            xtx, xty = np.zeros((features, features)), np.zeros((features, dims))
            for batch in batches(windows(archive, motions, args.window, args.hop, args.threads), args.batch):
                pose, motion = batch[:, 1:-1], batch[:, 1:-1] - batch[:, :-2]
                x = np.concatenate([pose, motion, np.ones(pose.shape[:2] + (1,), np.float32)], axis=2)
                x = x.reshape(-1, features).astype(np.float64)
                y = (batch[:, 2:] - batch[:, 1:-1]).reshape(-1, dims).astype(np.float64)
                loss_sum += float(np.mean((x @ weights - y) ** 2)) * len(batch)  # the last epoch's model
                xtx += x.T @ x
                xty += x.T @ y
                seen += len(batch)
                frames += batch.shape[0] * batch.shape[1]
            weights = np.linalg.solve(xtx + 1e-3 * np.eye(features), xty)
            seconds = time.perf_counter() - start
            print(f"epoch {epoch + 1}: {seen} windows, {frames} frames in {seconds:.2f} s = "
                  f"{frames / seconds:,.0f} frames/s; error of the model before it "
                  f"{np.sqrt(loss_sum / max(seen, 1)):.4f} cm RMS per coordinate")

if __name__ == "__main__":
    main()

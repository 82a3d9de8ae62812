"""One frame of a video (e.g. a lerobot-eval episode) as PNG: ``python scripts/video_frame.py VIDEO SECONDS OUT``."""

import sys

import av


def main(video: str, seconds: str, out: str) -> None:
    with av.open(video) as container:
        stream = container.streams.video[0]
        rate = float(stream.average_rate)
        frames = list(container.decode(video=0))
    index = min(len(frames) - 1, int(round(float(seconds) * rate)))
    frames[index].to_image().save(out)
    print(f"{out}: frame {index} of {len(frames)} ({rate:g} fps)")


if __name__ == "__main__":
    main(*sys.argv[1:])

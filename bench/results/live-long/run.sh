#!/bin/bash
cd /work/main
ring="livelong$$"
build/bin/blobcast-sim --scene dambreak --ring "$ring" --quiet --publish-every 5 &
sim=$!
timeout 150 build/bin/blobcast-view --ring "$ring" --backend egl --size 640x480 --frames 2000 \
  --shading glossy --at 0.5,0.2,0.125 --eye 1.15,0.8,1.55 --out /tmp/live-long/png \
  --stats /tmp/live-long/live.csv 2>/tmp/live-long/live.txt
echo "view rc=$?" >> /tmp/live-long/live.txt
kill -INT $sim; wait $sim

# The main job (scripts/main.sh): simulate a session, build datasets for both conditionings, train a
# short policy on each and compare them with the no-motion baseline. Sized to run in minutes on 2 cores;
# raise the numbers for a real experiment (the paper used ~90,000 frames and 100 epochs).
session:
  style: teacher          # teacher, musician, music_teacher
  seconds: 60
  seed: 1
train:
  epochs: 2
  batch_size: 32
evaluate:
  max_frames: 300

backend: tensorboard
progress_bar: true

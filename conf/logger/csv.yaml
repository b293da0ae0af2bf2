backend: csv
progress_bar: true

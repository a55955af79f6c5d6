# Chowdhary & Johnson ACC 2011, the static-recording baseline (published final sigma_min of the
# stack: 0.0265); everything else as concurrent_learning_acc_2011.yaml.
extends: concurrent_learning_acc_2011.yaml
name: literature_concurrent_learning_acc_2011_static
controller: {update: {recording: static}}

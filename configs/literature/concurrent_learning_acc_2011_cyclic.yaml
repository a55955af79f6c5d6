# Chowdhary & Johnson ACC 2011, the cyclic-recording baseline (published final sigma_min of the
# stack: 0.0980); everything else as concurrent_learning_acc_2011.yaml.
extends: concurrent_learning_acc_2011.yaml
name: literature_concurrent_learning_acc_2011_cyclic
controller: {update: {recording: cyclic}}

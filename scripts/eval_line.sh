# Sourced by the report scripts: eval_line OUT NAME MODEL ARGS... runs `$catf eval --model MODEL
# --json ARGS...` and appends its JSON line to OUT with the data set and model named.
eval_line() {
  local out=$1 name=$2 model=$3
  shift 3
  echo "eval: $name, model $model" >&2
  "$catf" eval --model "$model" --json "$@" 2>/dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin); d["dataset"]=sys.argv[1]; d["model_name"]=sys.argv[2]; print(json.dumps(d))' "$name" "$model" >> "$out"
}

# The training locations' manifests as --data flags: their val split is the validation set and
# their test split (whole recordings never trained on) the test set of the report scripts.
training_data() {
  local m=data/manifests
  echo "--data $m/DR_USA_Intersection_GL.txt --data $m/DR_USA_Intersection_MA.txt --data $m/DR_USA_Roundabout_EP.txt" \
    "--data $m/DR_USA_Roundabout_FT.txt --data $m/DR_USA_Intersection_EP0.txt --data $m/NGSIM_US101_train.txt"
}

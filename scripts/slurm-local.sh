#!/usr/bin/env bash
# A single-node SLURM on this machine for the campaign tests (Debian 12; needs root, no systemd):
# munge, MariaDB + slurmdbd (accounting, without which submitit never learns that a job died), slurmctld, slurmd.
#   scripts/slurm-local.sh install   apt-get install the packages when missing
#   scripts/slurm-local.sh start     configure and start what is not running; wait until a job can run
#   scripts/slurm-local.sh check     exit 0 when sinfo, sbatch and sacct work
# Idempotent: running it again leaves a working cluster alone.
set -euo pipefail
action="${1:-start}"
[ "$(id -u)" -eq 0 ] || { echo "slurm-local.sh: needs root" >&2; exit 1; }
packages=(slurmctld slurmd slurm-client slurmdbd munge mariadb-server)
conf=/etc/slurm
host="$(hostname -s)"
db_pass=odec-local-slurm

log() { echo "slurm-local.sh: $*" >&2; }

installed() { command -v slurmctld >/dev/null && command -v slurmdbd >/dev/null && command -v mariadbd >/dev/null \
    && command -v munged >/dev/null && command -v sbatch >/dev/null; }

install() {
    installed && return 0
    log "installing ${packages[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${packages[@]}" >/dev/null
}

check() {
    timeout 20 sinfo -h >/dev/null 2>&1 && timeout 20 sacct -n -X -S now-1minute >/dev/null 2>&1 \
        && [ -n "$(timeout 20 sinfo -h -o '%t' | grep -E 'idle|mix|alloc')" ]
}

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
    local seconds="$1" what="$2"; shift 2
    for _ in $(seq "$((seconds * 4))"); do
        if "$@" >/dev/null 2>&1; then return 0; fi
        sleep 0.25
    done
    log "timed out waiting for $what"; return 1
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then return 0; fi
    [ -f /etc/munge/munge.key ] || { mungekey --create 2>/dev/null || create-munge-key -f; }
    chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    wait_for 20 munged sh -c 'munge -n | unmunge'
}

start_mariadb() {
    if mysqladmin ping >/dev/null 2>&1; then return 0; fi
    mkdir -p /run/mysqld /var/log/mysql
    chown mysql:mysql /run/mysqld /var/log/mysql
    [ -d /var/lib/mysql/mysql ] || mariadb-install-db --user=mysql --datadir=/var/lib/mysql >/dev/null
    setsid nohup mariadbd --user=mysql --datadir=/var/lib/mysql --socket=/run/mysqld/mysqld.sock \
        --log-error=/var/log/mysql/error.log </dev/null >/dev/null 2>&1 &
    wait_for 60 mariadb mysqladmin ping
    mysql -e "CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY '$db_pass';
              GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"
}

write_config() {
    mkdir -p "$conf" /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/slurm
    cat > "$conf/slurmdbd.conf" <<EOF
# odec: local accounting for the campaign tests (scripts/slurm-local.sh)
AuthType=auth/munge
DbdHost=localhost
SlurmUser=root
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=$db_pass
StorageLoc=slurm_acct_db
LogFile=/var/log/slurm/slurmdbd.log
PidFile=/run/slurm/slurmdbd.pid
EOF
    chmod 600 "$conf/slurmdbd.conf"
    local node
    node="$(slurmd -C | head -1) NodeAddr=127.0.0.1 State=UNKNOWN"
    cat > "$conf/slurm.conf" <<EOF
# odec: a single-node cluster on localhost for the campaign tests (scripts/slurm-local.sh)
ClusterName=odec
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
MailProg=/bin/true
KillWait=5
ReturnToService=2
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
$node
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    install
    if check; then log "SLURM is up"; return 0; fi
    start_munge
    start_mariadb
    write_config
    if ! pgrep -x slurmdbd >/dev/null; then slurmdbd; fi
    wait_for 60 slurmdbd sh -c 'sacctmgr -n list cluster >/dev/null'
    sacctmgr -i add cluster odec >/dev/null 2>&1 || true
    if ! pgrep -x slurmctld >/dev/null; then slurmctld; fi
    wait_for 60 slurmctld scontrol ping
    if ! pgrep -x slurmd >/dev/null; then slurmd; fi
    wait_for 60 "the node to be idle" sh -c "sinfo -h -o '%t' | grep -Eq 'idle|mix|alloc'" \
        || scontrol update nodename="$host" state=resume
    wait_for 60 "the node to be idle" sh -c "sinfo -h -o '%t' | grep -Eq 'idle|mix|alloc'"
    wait_for 60 accounting sacct -n -X -S now-1minute
    log "SLURM is up: $(sinfo -h -o '%P %D %t' | head -1)"
}

case "$action" in
    install) install ;;
    start) start ;;
    check) check ;;
    *) echo "usage: $0 install|start|check" >&2; exit 2 ;;
esac
